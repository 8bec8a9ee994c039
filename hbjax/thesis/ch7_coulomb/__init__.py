"""Chapter 7: the Coulomb oscillator. Its tools are the library's (:mod:`hbjax.studies.coulomb`,
:mod:`hbjax.studies.qstc`, :mod:`hbjax.timeint.coulomb`); :mod:`.claims` registers the chapter's studies."""
