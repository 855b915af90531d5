"""livesketch.transfer."""
