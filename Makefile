.PHONY: setup test lint demo
setup:
	scripts/bootstrap.sh
# The tests start with the static gates: the import layers contract and mypy on the core packages.
test: setup lint
	.venv/bin/python -m pytest
lint: setup
	.venv/bin/lint-imports --no-cache
	.venv/bin/mypy
	.venv/bin/ruff check ir semantics shield smt qp_filter bench labguard_cli
demo: setup
	.venv/bin/labguard demo
