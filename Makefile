# Two commands on a fresh Debian/Ubuntu machine: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

# System packages the GL tests need: Mesa's EGL/GL (llvmpipe where there is
# no GPU), Xvfb for the real-window tests, xdotool to drive that window, and
# assimp-utils: an independent .x and BVH reader the tests compare poses with; nodejs and npm
# run three.js (FBXLoader, GLTFLoader, BVHLoader), the independent FBX, morph-target and BVH reference
# (installed by npm into .venv/node_three); chromium and its driver open the audit's report page.
APT_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri xvfb xdotool assimp-utils nodejs npm chromium chromium-driver
THREE_DIR := $(VENV)/node_three

.PHONY: venv run test test-fast system-deps node-deps notebook-js lint goldens character demos clean fuzz

# pytest-xdist: one worker per core. --dist loadgroup with the groups tests/conftest.py gives: a file's
# tests stay on one worker, in their order, so its module fixtures (a browser, an audit's first run)
# are made once, and every window test runs on one worker, one window at a time.
PYTEST_JOBS ?= auto
PYTEST := $(PY) -m pytest -q -n $(PYTEST_JOBS) --dist loadgroup
FAST   := not window and not oracle and not slow

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# apt-get only when something is missing and we are root; otherwise say what is missing. (npm
# counts as present when node's own distribution already ships it: NodeSource's nodejs does, and
# Debian's npm package then conflicts with it.)
system-deps:
	@missing=""; \
	for p in $(APT_PACKAGES); do \
	  dpkg -s $$p >/dev/null 2>&1 || { [ $$p = npm ] && command -v npm >/dev/null; } || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing:$$missing"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null) \
	      || echo "warning: apt-get could not install$$missing; the tests that need them will skip"; \
	  else \
	    echo "warning: missing system packages:$$missing (run as root or: sudo apt-get install$$missing)"; \
	  fi; \
	fi

run: venv
	$(VENV)/bin/viewer

# three.js for the three.js reference tests, outside the sources, and esbuild, which bundles it into the
# notebook widget; the tests skip with the reason without them.
node-deps: venv
	@{ test -f $(THREE_DIR)/node_modules/three/package.json && test -e $(THREE_DIR)/node_modules/.bin/esbuild; } \
	  || { command -v npm >/dev/null \
	  && npm install --silent --no-audit --no-fund --prefix $(THREE_DIR) three@0.170 esbuild@0.24 >/dev/null \
	  || echo "warning: npm could not install three.js and esbuild; the three.js and notebook tests will skip"; }

# The notebook widget's front end (viewer/notebook/static/, git-ignored, shipped as package data):
# js/widget.js and three.js bundled by esbuild, three's LICENSE beside it. Nothing comes from a CDN.
notebook-js: node-deps
	@$(PY) tools/build_notebook_js.py --node-dir $(THREE_DIR) >/dev/null \
	  || echo "warning: the notebook front end could not be built; the notebook tests will skip"

# Everything, as CI runs it (.ci/run: make lint, then this).
test: venv system-deps node-deps notebook-js
	$(PYTEST)

# The in-process lane (about a minute on 2 cores): no real window, no outside oracle (three.js, assimp,
# Chromium, Dask), nothing marked slow; see the markers in pyproject.toml.
test-fast: venv notebook-js
	$(PYTEST) -m "$(FAST)"

lint: venv
	$(VENV)/bin/ruff check viewer tests tools

# Coverage-guided fuzzing of every reader with atheris (not in CI, not in `make test`): the
# targets in turn under nice, FUZZ_MINUTES in all; see README, "Bad and hostile files".
FUZZ_MINUTES ?= 60
fuzz: venv
	$(PY) -m pip install --quiet -e '.[fuzz]'
	$(PY) tools/fuzz/run.py --minutes $(FUZZ_MINUTES)

# Regenerate the golden screenshots after an intended change of the renderer.
goldens: venv
	$(PY) -m pytest -q tests/render/test_goldens.py --update-goldens

# Rebuild the bundled character (assets/skater.glb) from its script.
character: venv
	$(PY) tools/build_character.py assets/skater.glb

clean:
	rm -rf $(VENV) build dist *.egg-info tests/_failures

# The engine's features on the bundled character, as GIFs in out/demos/.
demos: venv
	bash tools/demos.sh
