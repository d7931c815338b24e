"""The model readers: a file to a Scene (load: the format by extension, limits, progress; gltf/,
OBJ, PLY, STL). The runtime model they build is pixelview/scene/. docs/architecture.md, "Layout"."""
