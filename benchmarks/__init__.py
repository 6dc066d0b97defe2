"""Speed and memory benchmarks of mocaptutor: ``python -m benchmarks --help``."""
