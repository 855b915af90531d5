"""Headless-browser harness for the export tests (pages, local server, screenshots)."""
