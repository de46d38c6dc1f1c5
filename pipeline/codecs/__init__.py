"""Conversions between in-memory stage objects and the topics of a log."""
