# OS plumbing: atomic and appended files, descriptor writes, regular-file reads,
# subprocesses, host facts, the rules of the folders a command writes.
file(GLOB SYS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_sys STATIC ${SYS_SOURCES})
target_link_libraries(vplpool_sys PUBLIC vplpool_pipeline)
