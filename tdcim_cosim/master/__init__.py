"""The FMI master core: FMU slaves (co-simulation and model exchange), ports and units,
the system of blocks and connections, the fixed-step execution and its observers.

Depends on nothing else of the package but :mod:`tdcim_cosim.errors` and the controller
interface; the experiment layer builds on it.
"""
