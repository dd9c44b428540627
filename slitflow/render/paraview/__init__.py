"""ParaView's side of the pictures: the state ``slitflow paraview`` writes and renders.

``state`` (the case's ``SETTINGS`` and the state file; ``screenshot()`` runs pvpython under
xvfb-run), ``scene`` (the scene the state builds), ``screenshot`` (the epilogue pvpython runs to
save a PNG) and ``probe`` (a pvpython script that opens a ``.pvd`` and reports what it holds).
``scene``, ``screenshot`` and ``probe`` run inside ParaView's own Python, so they import nothing
but ParaView and the standard library; this package's ``__init__`` imports nothing either.
"""
