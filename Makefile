# Two commands do everything on a fresh machine (Python 3.11 with venv):
#   make demo   set up, then run the main job (the simulated P1+2 task over Cyclone DDS)
#   make test   set up, then run the whole test suite
VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed

.PHONY: demo test bench setup clean

$(STAMP): requirements.txt requirements-test.txt setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements-test.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/prehensile-push launch --scenario config/scenarios/p12_to_minus45.yaml --backend dds --results results/demo.json --plot results/demo.png

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(VENV)/bin/prehensile-push bench transport

clean:
	rm -rf $(VENV) results .pytest_cache
