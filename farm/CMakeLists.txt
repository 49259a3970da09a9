# The farm (docs/farm.md): a job split into tasks, the job folder and its
# scripts, Slurm submission, the staged merge. What a task renders is decided
# here; the render itself is the CLI's (cli/farm_command.cpp), so no GL here.
file(GLOB FARM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_farm STATIC ${FARM_SOURCES})
target_link_libraries(vplpool_farm
  PUBLIC vplpool_run vplpool_record vplpool_formats vplpool_sys vplpool_pipeline nlohmann_json::nlohmann_json)
