"""Bind and accumulate: a makeup's patterns bound to the AU lattices, deformed to Drawings."""
