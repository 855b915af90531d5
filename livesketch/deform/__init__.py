"""livesketch.deform."""
