"""isph: stabilized incompressible SPH (Asai et al. 2012) as a co-simulation component.

    import isph
    c = isph.Component.from_file("cases/dam_break_2d.toml", set={"time.end": 0.5})
    c.initialize()
    t, h = 0.0, 0.01
    while t < 0.5 - 1e-12:
        c.do_step(t, h)
        t = c.time
        print(t, c.probes["p_corner"], c.body_mean_load("tank")[0])

SI units throughout. Errors raise `IsphError` (a malformed case `CaseError`, a bad
argument `ValueError`, an unknown probe or body `KeyError`) with the component's message.
"""

from ._isph import CaseError, Component, IsphError, __version__

__all__ = ["Component", "IsphError", "CaseError", "__version__"]
