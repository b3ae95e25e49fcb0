# The two set-up commands of the README:
#   make demo   install Debian packages, build the CLI and the default database (release, no
#               tests or benchmarks), run the main job
#   make test   install Debian packages, build and run the whole test suite
#               (release build with gcc, then the AddressSanitizer + UBSan build with clang,
#               which also holds the fuzzers, then fuzz smoke runs;
#               docs/testing.md)
# Both are idempotent. Set CI=true to turn warnings into errors.

JOBS      ?= $(shell nproc)
WERROR    := $(if $(filter true 1 yes,$(CI)),ON,OFF)
DEMO_WAV  ?= /usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav
DEMO_OUT  := build/demo

.PHONY: all deps viewer-deps facemesh-deps configure build demo python test test-release test-asan test-fuzz bench clean

all: build

deps:
	@scripts/install-deps.sh

# npm packages of the browser viewer (viewer/): three, and playwright-core for its test.
viewer-deps:
	@scripts/npm-deps.sh viewer

# npm package of the video importer (facemesh/): MediaPipe Face Mesh.
facemesh-deps:
	@scripts/npm-deps.sh facemesh

configure: deps
	cmake --preset release -DHEADMOTION_WERROR=$(WERROR)

build: configure
	cmake --build --preset release -j $(JOBS)

# Only what the main job runs: the CLI and the default database (apps/headmotion/CMakeLists.txt).
demo: configure
	cmake --build --preset release -j $(JOBS) --target headmotion_demo
	@mkdir -p $(DEMO_OUT)
	@# The speech beside its motion, for the viewer link of the README.
	ln -sfn $(DEMO_WAV) $(DEMO_OUT)/librivox.wav
	build/release/apps/headmotion/headmotion synth $(DEMO_WAV) -o $(DEMO_OUT)/librivox.bvh \
	  --explain $(DEMO_OUT)/librivox.explain.json
	build/release/apps/headmotion/headmotion synth $(DEMO_WAV) -o $(DEMO_OUT)/librivox.glb
	build/release/apps/headmotion/headmotion plot-motion $(DEMO_OUT)/librivox.bvh --audio $(DEMO_WAV) \
	  -o $(DEMO_OUT)/librivox.png
	@echo "demo: head motion for $(DEMO_WAV) on the built-in database:"
	@echo "  $(DEMO_OUT)/librivox.bvh (Blender, MotionBuilder), $(DEMO_OUT)/librivox.glb (engines, viewer),"
	@echo "  $(DEMO_OUT)/librivox.png (yaw, pitch and roll over the segmented pitch contour),"
	@echo "  $(DEMO_OUT)/librivox.explain.json (the database segment and every cost behind each segment)"
	@echo "  $(DEMO_OUT)/librivox.wav (a link to the speech)"
	@echo "  play them with the audio in the browser: make viewer-deps && node viewer/serve.mjs (docs/viewer.md)"

# The Python module for the system python3 (docs/embedding.md): built in the release tree and
# installed with its built-in database into that interpreter's site-packages (sysconfig's
# platlib; /usr/local/lib/python3.11/dist-packages on Debian 12, through sudo unless root).
# Needs no network apart from the Debian packages.
SUDO := $(if $(filter 0,$(shell id -u)),,sudo)
python: configure
	cmake --build --preset release -j $(JOBS) --target headmotion_python
	$(SUDO) cmake --install build/release --component python
	cd / && /usr/bin/python3 -c "import headmotion; print('python3: headmotion', headmotion.__version__, 'from', headmotion.__file__)"

test-release: build viewer-deps facemesh-deps
	ctest --preset release -j $(JOBS)

test-asan: deps
	cmake --preset asan -DHEADMOTION_WERROR=$(WERROR)
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# The fuzzers live in the sanitizer build (clang): test-asan has built them already.
test-fuzz: deps
	cmake --preset asan -DHEADMOTION_WERROR=$(WERROR)
	cmake --build --preset asan -j $(JOBS) --target headmotion_fuzzers
	scripts/run-fuzzers.sh build/asan/tests/fuzz $(or $(FUZZ_SECONDS),15) $(JOBS)

test: test-release test-asan test-fuzz

bench: build
	bench/run-all.sh

clean:
	rm -rf build
