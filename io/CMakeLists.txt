# What the program reads and writes, in three rooms, each a target whose link
# line allows only the arrows below (docs/architecture.md):
#   sys/     OS plumbing: whole-file and appended writes, regular-file reads,
#            subprocesses, host facts, the folder rules   -> pipeline
#   formats/ file formats: YAML configs, glTF/Draco in and GLB out, images,
#            .vdb, OpenColorIO, URI policy, the generated scenes -> sys, pipeline
#   record/  what a run leaves behind: the run folder and run.json, the
#            report and its plots, the contact sheet, the video, the sweep
#            report                                         -> formats, sys, pipeline
add_subdirectory(sys)
add_subdirectory(formats)
add_subdirectory(record)
