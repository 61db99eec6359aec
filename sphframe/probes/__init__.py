"""Probes and gauges declared in a scenario's ``probes:`` section (:mod:`sphframe.probes.schema`),
sampled during the run into the output dataset (:mod:`sphframe.probes.recorder`); what each one
measures is in :mod:`sphframe.probes.sampling`, on plain arrays."""
