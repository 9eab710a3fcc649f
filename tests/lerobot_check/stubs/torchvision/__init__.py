"""Stand-in for torchvision (no CPU build for this torch on PyPI): LeRobot imports it for images and videos only."""
import types
transforms = types.ModuleType("torchvision.transforms")
