"""Figure functions (filled by their issue)."""
__all__: list[str] = []
