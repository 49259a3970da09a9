# A Latin-1 string: it failed after GL had started, "invalid UTF-8 byte" (issue 24).
scene: "café.glb"
output: {folder: "résultat"}
