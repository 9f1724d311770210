"""Interactive exploration: the live explorer served to a browser (``cranedyn explore``) and the
self-contained HTML page of a finished sweep (``cranedyn sweep-explore``).

Bokeh is imported only by the modules that draw (:mod:`.app`, :mod:`.sweep_page`); the
controls, the runner and the readouts are plain Python, tested without a browser.
"""
