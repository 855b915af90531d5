"""livesketch.commands."""
