"""Chapter 8: the Griffin damper. :mod:`.study` (the FRF families of Figs 8.3 ff.), :mod:`.peaks` (peak scans and
the time-integration references), :mod:`.claims` (the chapter's registered studies)."""
