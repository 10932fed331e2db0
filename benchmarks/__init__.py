"""Benchmarks, run by hand (`python -m benchmarks`), each printing ratios against baselines it
measures in the same run. Not tests."""
