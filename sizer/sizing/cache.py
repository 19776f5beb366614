"""NLPs kept by structure, for either model: built once, re-solved with new limits (a sweep's points)."""

from __future__ import annotations


class NLPCache:
    """NLPs by structure key: limits are parameters, so the same structure is the same NLP, and a warm
    start is only warm on the NLP its point belongs to."""

    def __init__(self):
        self._nlps: dict = {}

    def built(self, key, build):
        """The NLP of ``key``, built by ``build()`` the first time."""
        if key not in self._nlps:
            self._nlps[key] = build()
            self._nlps[key].structure_key = key
        return self._nlps[key]

    def adopt(self, nlp) -> None:
        """Serve ``nlp`` (a warm start's, built in another cache) for its structure."""
        key = getattr(nlp, "structure_key", None)
        if key is not None:
            self._nlps.setdefault(key, nlp)
