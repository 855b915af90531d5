"""livesketch.ui."""
