"""Cyclic symmetry: the travelling-wave sector problem, the full assembly, nodal-diameter analyses (internal).

The public names are in :mod:`hbjax.models.cyclic` (``hb.models.cyclic``, ``hb.models.bladed_disk``) and
:mod:`hbjax.studies.mistuning`; the modules here each have one job:

- :mod:`.rotation`: the time shift of Fourier coefficients, the operator that relates neighbouring sectors;
- :mod:`.interface`: the inter-sector coupling and the element through which one sector sees its neighbours;
- :mod:`.assembly`: the full N-sector model (sector-major DOFs), mistuning, the fixed-interface sector;
- :mod:`.linear`: block-circulant linear algebra per nodal diameter (frequencies, exact linear responses);
- :mod:`.mistuning`: the linear mistuned system per sample, blade peaks, amplification factor, localisation;
- :mod:`.floquet`: the travelling wave's stability, one Hill problem of one sector per nodal diameter.
"""
