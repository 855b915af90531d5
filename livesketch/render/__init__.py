"""livesketch.render."""
