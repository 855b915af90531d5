"""livesketch.tracking."""
