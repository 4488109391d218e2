# Transport tests. Every test runs DDS on the loopback config only (CYCLONEDDS_URI below) and in
# a domain of its own, so that parallel ctest runs never meet each other.
if(NOT FFMPC_WITH_DDS)
  return()
endif()

set(FFMPC_DDS_TEST_ENV
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/configs/cyclonedds/loopback.xml")

add_executable(transport_peer transport_peer.cpp)
target_link_libraries(transport_peer PRIVATE ffmpc::transport)
ffmpc_set_warnings(transport_peer)

function(ffmpc_add_transport_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ffmpc::transport ffmpc_test_process GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FFMPC_TRANSPORT_PEER="$<TARGET_FILE:transport_peer>"
    FFMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} transport_peer)
  ffmpc_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "${FFMPC_DDS_TEST_ENV}" TIMEOUT 120)
endfunction()

ffmpc_add_transport_test(test_transport test_transport.cpp)
ffmpc_add_transport_test(test_transport_affinity test_affinity.cpp)
ffmpc_add_transport_test(test_transport_processes test_transport_processes.cpp)
ffmpc_add_transport_test(test_transport_two_hosts test_transport_two_hosts.cpp)
ffmpc_add_transport_test(test_transport_writer_gate test_writer_gate.cpp)
ffmpc_add_transport_test(test_transport_cdr test_cdr.cpp)

# scripts/dds_security_keys (DDS Security, docs/dds.md): a second run into the same folder changes
# nothing; without openssl on PATH it fails saying so; a folder of a git work tree is refused
# unless git ignores it. No private key is under the repository, and the check finds one where
# there is one (a folder the script filled).
set(FFMPC_KEYS_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/dds_security_keys)
set(FFMPC_NO_KEYS_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/check_no_private_keys)
add_test(NAME Security.KeysScriptIsIdempotent
         COMMAND sh -c "d=$(mktemp -d) && bash \"$1\" \"$d/k\" && a=$(cat \"$d\"/k/* | md5sum) && bash \"$1\" \"$d/k\" && b=$(cat \"$d\"/k/* | md5sum) && [ \"$a\" = \"$b\" ] && ls \"$d/k\" | grep -qx permissions_rogue.p7s; rc=$?; rm -rf \"$d\"; exit $rc"
                 check ${FFMPC_KEYS_SCRIPT})
add_test(NAME Security.KeysScriptSaysWhenOpensslIsMissing
         COMMAND sh -c "d=$(mktemp -d) && out=$(env PATH=/nonexistent /bin/bash \"$1\" \"$d/k\" 2>&1); rc=$?; rm -rf \"$d\"; [ $rc -ne 0 ] && echo \"$out\" | grep -q 'openssl not found on PATH'"
                 check ${FFMPC_KEYS_SCRIPT})
add_test(NAME Security.KeysScriptRefusesAFolderGitWouldCommit
         COMMAND sh -c "d=$(mktemp -d) && git -C \"$d\" init -q && printf 'ignored/\\n' > \"$d/.gitignore\" && ! bash \"$1\" \"$d/keys\" 2>/dev/null && [ ! -e \"$d/keys/ca.key\" ] && bash \"$1\" \"$d/ignored\" >/dev/null; rc=$?; rm -rf \"$d\"; exit $rc"
                 check ${FFMPC_KEYS_SCRIPT})
add_test(NAME Security.NoPrivateKeyInTheRepository COMMAND ${FFMPC_NO_KEYS_SCRIPT} ${PROJECT_SOURCE_DIR})
add_test(NAME Security.NoPrivateKeyCheckFindsAKey
         COMMAND sh -c "d=$(mktemp -d) && bash \"$1\" \"$d\" >/dev/null && ! \"$2\" \"$d\" 2>/dev/null; rc=$?; rm -rf \"$d\"; exit $rc"
                 check ${FFMPC_KEYS_SCRIPT} ${FFMPC_NO_KEYS_SCRIPT})
set_tests_properties(Security.KeysScriptIsIdempotent Security.KeysScriptSaysWhenOpensslIsMissing
                     Security.KeysScriptRefusesAFolderGitWouldCommit
                     Security.NoPrivateKeyInTheRepository Security.NoPrivateKeyCheckFindsAKey
                     PROPERTIES LABELS dds TIMEOUT 60)
