# The CPU ground-truth renderer: a path tracer on Embree 3 and TBB over the
# pipeline's scene and frame model. Links no GL and no image-file library.
add_library(vplpool_reference STATIC reference_renderer.cpp traced_surfaces.cpp)
target_link_libraries(vplpool_reference PUBLIC vplpool_pipeline PRIVATE embree TBB::tbb)
