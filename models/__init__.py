"""Robot models, installed as the package ``drake_nav.models`` (see drake_nav.resources)."""
