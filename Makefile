# robomimic-xfer: `make demo` runs the main job on the bundled sample, `make test` runs the tests.
# Both create the virtual environment in .venv on first use; nothing is installed by hand.

PYTHON ?= python3
VENV ?= .venv
STORE ?= xfer-store
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LEROBOT_CHECK := $(VENV)/lerobot-check

.PHONY: setup demo test browser bench bench-train leaderboards sample clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	# the CPU build of torch first: an unpinned torch pulls a multi-GB CUDA build
	$(BIN)/pip install --quiet -c constraints.txt torch==2.13.0
	# the tested set (constraints.txt) that the committed leaderboards were written with
	$(BIN)/pip install --quiet -c constraints.txt -e '.[test]'
	$(BIN)/pip check
	touch $(STAMP)

setup: $(STAMP)

# LeRobot's own dataset class, for the test that our LeRobot datasets load in it: its pins clash with this
# environment's, so it goes into a folder of its own (tests/lerobot_check/requirements.txt says why)
$(LEROBOT_CHECK)/.installed: tests/lerobot_check/requirements.txt | $(STAMP)
	rm -rf $(LEROBOT_CHECK)
	$(BIN)/pip install --quiet --no-deps --target $(LEROBOT_CHECK) -r tests/lerobot_check/requirements.txt
	touch $@

demo: $(STAMP)
	$(BIN)/xfer ingest --store $(STORE)
	$(BIN)/xfer robots check solo8
	$(BIN)/xfer retarget --robot solo8 --method mask --store $(STORE)
	$(BIN)/xfer retarget --robot solo8 --method ik --store $(STORE)
	$(BIN)/xfer motions --store $(STORE)
	$(BIN)/xfer train --robot solo8 --motion saytap-solo8-mask-trot-forward-slowly --preset quick --store $(STORE) --run-dir runs/demo-solo8 --force
	$(BIN)/xfer eval --baseline open-loop --robot solo8 --motion saytap-solo8-mask-trot-forward-slowly --store $(STORE)
	$(BIN)/xfer eval runs/demo-solo8 --store $(STORE)
	$(BIN)/xfer view runs/demo-solo8 --store $(STORE)

# the real-browser test of the web viewer needs Chromium: installed where the machine allows, loudly noted where not
browser:
	bash tests/viz/install_chromium.sh

test: $(STAMP) $(LEROBOT_CHECK)/.installed browser
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/ingest.py
	$(BIN)/python benchmarks/retarget.py
	$(BIN)/python benchmarks/retarget.py --robot anymal_c
	$(BIN)/python benchmarks/env_throughput.py
	$(BIN)/python benchmarks/recording.py

bench-train: $(STAMP)
	$(BIN)/python benchmarks/train_solo8.py --minutes 15

leaderboards: $(STAMP)
	$(BIN)/xfer bench smoke
	$(BIN)/xfer bench go1_to_solo8

sample: $(STAMP)
	$(BIN)/python datasets/build_saytap_sample.py
	$(BIN)/python datasets/build_saytap_lerobot_sample.py

clean:
	rm -rf $(VENV) $(STORE)
