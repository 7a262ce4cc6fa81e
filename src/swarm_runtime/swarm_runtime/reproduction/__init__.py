"""Reproducing the thesis' experiments through the ROS swarm (``scripts/reproduce_thesis.sh``), by job.

``experiments`` is the registry as data (scenario, claim, variants, check,
figure per experiment), ``claims`` the checks that judge a claim on the
measurements, ``runner`` runs every variant through run_swarm.sh and
measures it (field_server.metrics), ``report`` writes results.md.
"""
