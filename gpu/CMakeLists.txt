# Headless OpenGL 4.5: EGL / OSMesa opened with dlopen at run time, GL entry
# points through a glad2 loader generated at build time, GLSL embedded.
find_program(GLAD_EXECUTABLE glad REQUIRED)
set(GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
  COMMAND ${GLAD_EXECUTABLE} --quiet --api gl:core=4.5 --extensions= --reproducible
          --out-path ${GLAD_DIR} c
  COMMENT "Generating the GL 4.5 core loader with glad" VERBATIM)
add_library(vplpool_glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(vplpool_glad PUBLIC ${GLAD_DIR}/include)

# Shaders: gpu/shaders/*.glsl and the headers C++ shares with them
# (host_device_shared.h) become one generated source with a lookup table.
file(GLOB SHADER_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl
     ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.h)
set(SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_CPP} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
          -DGLOB=*.glsl,*.h -DSYMBOL=kEmbeddedShaders -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${SHADER_FILES} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding GLSL shaders" VERBATIM)

file(GLOB GPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vplpool_gpu STATIC ${GPU_SOURCES} ${SHADER_CPP})
target_link_libraries(vplpool_gpu PUBLIC vplpool_pipeline PRIVATE vplpool_glad ${CMAKE_DL_LIBS})
target_include_directories(vplpool_gpu PRIVATE /usr/include)
