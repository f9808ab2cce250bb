# The golden model: untimed reference kernels shared by every other model.
set(RBSIM_TEASET_DIR ${PROJECT_SOURCE_DIR}/data/teaset)
rbsim_embed_files(teaset_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/teaset_data.cpp
  RBSIM_TEAPOT_DATA ${RBSIM_TEASET_DIR}/teapot
  RBSIM_TEACUP_DATA ${RBSIM_TEASET_DIR}/teacup
  RBSIM_TEASPOON_DATA ${RBSIM_TEASET_DIR}/teaspoon)

rbsim_model_library(golden
  SOURCES
    patch.cpp
    evaluate.cpp
    number.cpp
    subdivide.cpp
    box.cpp
    intersect.cpp
    leaf.cpp
    shapes.cpp
    teaset.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/teaset_data.cpp
  PUBLIC glm::glm rbsim::options)
