"""The flight-software filter generated from a Problem, and its consistency
check against a simulated truth (issue 17; docs/FILTER.md).

* :func:`lincov.filter.generate.generate` - Problem -> C99 EKF library files;
* :func:`lincov.filter.check.filter_check` - truth simulation, the compiled
  filter fed its measurements, sigma ratios and NEES against their bounds.
"""
