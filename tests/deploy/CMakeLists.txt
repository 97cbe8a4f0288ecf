# The deployment files' invariants (deploy/k8s, deploy/compose.yaml,
# deploy/systemd), parsed with python3-yaml; no cluster runs here.
add_test(NAME deploy_manifests_hold_their_invariants
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_manifests.py ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_manifests_hold_their_invariants PROPERTIES LABELS deploy)
