"""The study's files as records: what ``results.json``, ``traces.npz`` and the CSV files
hold, declared once for the modules that write them (``study/``) and the ones that read
them (``reporting/``).

Nothing here computes a study; the modules import no more than the run registry and the
actuators' names, so that a reader of the files needs none of the study.
"""
