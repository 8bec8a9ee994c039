"""Chapter 9: the self-excited ring. :mod:`.study` (the snaking run, its seeds and time-integration checks),
:mod:`.snaking_steps`, :mod:`.claims` and :mod:`.pairs` (the chapter's registered studies)."""
