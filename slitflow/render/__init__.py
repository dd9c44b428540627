"""Pictures and movies of the flow, rendered off-screen with VTK (through pyvista).

``gl`` (is there a GL context; :class:`~slitflow.render.gl.RenderUnavailable`), ``scene``
(bed, outline, barrier and grains as meshes), ``camera`` (the one
:class:`~slitflow.render.camera.Camera`, and a study's cameras and speed scale, from the
geometry), ``palette`` (the colours of every picture, here and in ParaView), ``picture`` (one
frame -> one PNG), ``moments`` (which frames: first arrival, peak load, end), ``sources`` (the
frames of a run folder or an archive), ``study`` (every picture of a study and the contact
sheet, for ``report`` and ``render``), ``sheet`` (the contact sheet), ``movie`` (MP4 or GIF of
the dumps), ``paraview`` (the ParaView state of ``slitflow paraview``). What is drawn:
docs/pictures.md.
"""
