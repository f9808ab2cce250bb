# The golden model: untimed reference kernels shared by every other model.
set(RBSIM_TEASET_DIR ${PROJECT_SOURCE_DIR}/data/teaset)
file(READ ${RBSIM_TEASET_DIR}/teapot RBSIM_TEAPOT_DATA)
file(READ ${RBSIM_TEASET_DIR}/teacup RBSIM_TEACUP_DATA)
file(READ ${RBSIM_TEASET_DIR}/teaspoon RBSIM_TEASPOON_DATA)
configure_file(teaset_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/teaset_data.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${RBSIM_TEASET_DIR}/teapot ${RBSIM_TEASET_DIR}/teacup ${RBSIM_TEASET_DIR}/teaspoon)

add_library(rbsim_golden STATIC
  patch.cpp
  evaluate.cpp
  number.cpp
  subdivide.cpp
  box.cpp
  intersect.cpp
  leaf.cpp
  shapes.cpp
  teaset.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/teaset_data.cpp)
add_library(rbsim::golden ALIAS rbsim_golden)
target_include_directories(rbsim_golden PUBLIC ${PROJECT_SOURCE_DIR}/models)
target_link_libraries(rbsim_golden PUBLIC glm::glm rbsim::options PRIVATE rbsim::warnings)
