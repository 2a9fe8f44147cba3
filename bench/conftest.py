"""pytest configuration for the benchmark suite."""


def pytest_configure(config):
    # The repo's pytest config passes --benchmark-disable so that CI runs every benchmark once, and
    # pytest-benchmark refuses --benchmark-only beside it; asking for --benchmark-only means timings
    # are wanted, so let it re-enable them. (This hook runs before pytest-benchmark's, which is trylast.)
    if config.getoption("benchmark_only", default=False):
        config.option.benchmark_enable = True
