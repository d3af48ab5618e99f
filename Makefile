.PHONY: setup test lint demo
setup:
	scripts/bootstrap.sh
test: setup
	.venv/bin/python -m pytest
lint: setup
	.venv/bin/lint-imports
demo: setup
	.venv/bin/labguard demo
