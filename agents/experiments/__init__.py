"""Experiments built on the policies: several policies compared (:mod:`.compare`), the largest recoverable push
(:mod:`.push_sweep`), grid / random searches (:mod:`.sweep`), the throughput bench (:mod:`.bench`), figures
(:mod:`.plots`) and the reproductions of the source documents (:mod:`.reproduce`).

Every episode is scored by :func:`agents.evaluate.evaluate`; policies are named as :func:`agents.registry.
make_policy` takes them.
"""
