# Convenience wrapper; the README's commands are the scripts themselves.
.PHONY: run test build clean
run:
	bash scripts/run.sh
test:
	bash scripts/test.sh
build:
	bash scripts/setup.sh
clean:
	rm -rf build build-asan build-tsan
