"""The chain: a frame decided (plan, steps), requested (request, pose), run (executor, pipeline)
and handed back (frame, visibility). docs/architecture.md, "Layout"."""
