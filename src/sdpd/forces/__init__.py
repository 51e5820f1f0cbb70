"""Forces beside the pair model: external body forces (:mod:`.body`)."""
