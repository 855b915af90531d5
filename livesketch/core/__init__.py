"""livesketch.core."""
