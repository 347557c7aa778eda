# aemrs: `make help` lists the targets. The README's two commands are `make train` and `make test`.
PY ?= python3
# The core is built for the CPU of the machine that builds it (AVX2 and the like where there
# is such a CPU: 1.08-1.11x on this project's bench, docs/speed.md), with the same results bit
# for bit as a portable build (package-smoke checks it). `make install CPU=x86-64` builds for
# every x86-64 CPU; a RUSTFLAGS of your own (even an empty one) replaces this one; the wheel
# and the sdist `make package-smoke` builds are always portable.
CPU ?= native
RUSTFLAGS ?= -C target-cpu=$(CPU)
export RUSTFLAGS

.PHONY: help install train test rust-test py-test lint package-smoke bench fidelity mutants

help: ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/'

install: ## build the Rust core and install aemrs (editable) with rerun, matplotlib, ray, pytest, ruff
	$(PY) -m pip install -q -e '.[dev]'

train: install ## the main job: the paper's case 1, recorded into out.rrd, with figures
	aemrs train --case 1 --rerun out.rrd --figures

test: install rust-test py-test ## build and run every test (cargo test, then pytest)

rust-test: ## the Rust tests of aem-core
	cargo test

py-test: ## the Python tests (slow ones deselected; add -m slow to run them)
	$(PY) -m pytest -q

lint: ## formatters, linters, the import contract (lint-imports), the stub check (mypy.stubtest) and mypy, as CI runs them
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	ruff check python tests bench scripts
	ruff format --check python tests bench scripts
	lint-imports --no-cache
	$(PY) -m mypy.stubtest aemrs._core
	$(PY) -m mypy

package-smoke: install ## cargo package aem-core; build the sdist and the abi3 manylinux2014 wheel (zig), pip install each in a fresh venv and run aemrs
	PY=$(PY) scripts/package-smoke.sh

# Mutation testing (`cargo install --locked cargo-mutants`): config in .cargo/mutants.toml,
# results in docs/mutants.md. A full run of aem-core is long (about 1670 mutants, each an
# incremental build and the cargo tests): MUTANTS_ARGS narrows it, e.g.
#   make mutants MUTANTS_ARGS='-f crates/aem-core/src/controller/baseline.rs -- --test baselines'
MUTANTS_ARGS ?=
mutants: ## cargo-mutants over aem-core with its cargo tests (long; MUTANTS_ARGS narrows it)
	command -v cargo-mutants >/dev/null || cargo install --locked cargo-mutants
	cargo mutants --package aem-core -j 1 $(MUTANTS_ARGS)

bench: install ## criterion bench of evaluate and the Python bench scripts
	cargo bench -p aem-core --bench evaluate
	$(PY) bench/bench_evaluate.py
	$(PY) bench/bench_ga.py

fidelity: install ## the fidelity study of Table 1 on both room sets, with the bounding ceiling: docs/fidelity.md, its manifest and figures
	aemrs study --ceiling-preset bounding

# Every speed figure of the README (its Speed table and headline) and of docs/speed.md,
# under the run defaults, each table naming its settings.
BENCH_EVALUATE = bench/bench_evaluate.py --repeat 15 --end-to-end --reproduce --sweep --runs 7 --markdown docs/speed.md --markdown README.md
BENCH_GA = bench/bench_ga.py --runs 21 --markdown docs/speed.md
BENCH_GYM = bench/bench_gym.py --markdown docs/speed.md

.PHONY: results
results: install ## the README's Results and Speed: docs/results.md (aemrs reproduce --seeds 10), docs/speed.md and the README's speed figures (bench scripts)
	aemrs reproduce --seeds 10 --out runs/reproduce --quiet
	aemrs results runs/reproduce --doc docs/results.md
	$(PY) $(BENCH_EVALUATE)
	$(PY) $(BENCH_GA)
	$(PY) $(BENCH_GYM)

# Fuzzing (cargo-fuzz, nightly; `cargo install cargo-fuzz`): crates/aem-core/fuzz, its own
# workspace. Both targets check that every input loads or is refused with a room error
# naming where, in under a second (-timeout=1); a finding is saved to fuzz/artifacts/.
FUZZ_SECONDS ?= 600
FUZZ_RUN = cd crates/aem-core/fuzz && mkdir -p corpus/rooms corpus/room_spec && cargo +nightly fuzz run -s none

.PHONY: fuzz fuzz-ci fuzz-tools
fuzz-tools: ## install cargo-fuzz when it is missing (the nightly toolchain must be there)
	cargo +nightly --version
	command -v cargo-fuzz >/dev/null || cargo install --locked cargo-fuzz

fuzz: fuzz-tools ## long fuzz run of the room parser and validator: FUZZ_SECONDS (600) per target
	$(FUZZ_RUN) rooms corpus/rooms seeds/rooms -- -max_total_time=$(FUZZ_SECONDS) -timeout=1 -rss_limit_mb=4096 -print_final_stats=1
	$(FUZZ_RUN) room_spec corpus/room_spec -- -max_total_time=$(FUZZ_SECONDS) -timeout=1 -rss_limit_mb=4096 -print_final_stats=1

fuzz-ci: ## the short fuzz run CI makes: 20 s per target, about 50 s (plus the first build)
	$(MAKE) fuzz FUZZ_SECONDS=20
