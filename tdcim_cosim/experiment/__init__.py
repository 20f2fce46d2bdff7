"""The experiment layer: the YAML schema, the built-in plants and their FMU builds, reference
trajectories, and the runner that turns an experiment into a system on the master and runs it.
"""
