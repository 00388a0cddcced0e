# procam_render: EGL/GLES rendering; depends on vision and sched.
pkg_check_modules(RENDER_EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(RENDER_GLES REQUIRED IMPORTED_TARGET glesv2)
# glTF scenes (render/mesh_gltf.cpp): Debian's libtinygltf-dev ships the compiled library.
pkg_check_modules(RENDER_GLTF REQUIRED IMPORTED_TARGET tinygltf)
find_package(glm REQUIRED)
procam_add_library(procam_render ${CMAKE_CURRENT_SOURCE_DIR} RECURSE)
target_link_libraries(procam_render ${PROCAM_LIB_SCOPE} procam_vision procam_sched
                      PkgConfig::RENDER_EGL PkgConfig::RENDER_GLES PkgConfig::RENDER_GLTF
                      glm::glm)
