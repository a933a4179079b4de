"""Trials at scale: one plan run on many seeds, counted, stored and explained (thesis §4.1.4, §4.7).

The thesis's evidence is counted runs (517 SOMASS assemblies, 2.3 % failed,
§4.1.4; the vision system's 12 of 12, §4.7).  This package is the machinery
behind ``somass trials``: a trial spec and its content hashes (``spec``), the
results database (``db``), the engines that run trials in a process pool or
on Dask (``engine``), the summary with its Wilson interval and failure
taxonomy (``summary``), the progress bar (``progress``) and the HTML reports
(``report_html``, ``run_report``).

It never imports ``sim``: the composition root (``somass/cli.py``) hands the
engine a picklable trial function that builds the cell.
"""
