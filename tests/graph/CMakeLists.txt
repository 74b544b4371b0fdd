# Runtime tests: params, registry, loader, executor, harness, signals.
