"""``pixelview bench`` and its sections (the command itself: ``bench.command``).

The package's own import is light, so that each section's module runs as
``python -m pixelview.bench.NAME`` without being imported first by the package (runpy's
warning). The modules: ``command`` (the ``pixelview bench`` command), ``timing`` (the
measurement rules), ``machine`` (machine and driver strings, memory bandwidth), ``scenes`` and
``cases`` (what is measured, the paper's tables), ``runner`` (the sections), ``accuracy``
(errors against the float64 reference), ``opencv_chain`` (the CPU chain), ``traffic`` (bytes
per frame), ``report``, ``analysis`` and ``plots`` (the outputs).
"""
