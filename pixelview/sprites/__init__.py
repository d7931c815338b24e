"""The sprite pipeline: frames chosen (clips), rendered into atlas pages (atlas, atlas_rules),
assembled into a typed Sheet (render, sheet, trim, checks), many models at once (batch), the
``pixelview sprites`` command (cli) and the writers (export/). docs/architecture.md, "Layout"."""
