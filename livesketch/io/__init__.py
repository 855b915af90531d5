"""livesketch.io."""
