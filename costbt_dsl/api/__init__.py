"""The public Python API, re-exported from :mod:`costbt_dsl` (import it from there)."""
