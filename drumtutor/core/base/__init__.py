"""Infrastructure every layer uses: errors, paths, limits, atomic writes, confinement,
TOML helpers, the disk cache, thread flags, small vector products."""
