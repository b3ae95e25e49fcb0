# One static library per pipeline stage; each depends only on the stages above it:
#   core -> audio -> pitch -> prosody -> motion -> corpus -> database -> synthesis
# render (the ball head, videos through ffmpeg, the pitch and motion figures and the cairo
# figure kit they share) depends on motion and prosody.
# evaluation (held-out takes, baselines, metrics, reports) depends on synthesis and prosody,
# and on render for the report's figures.
# live (pose senders for avatar apps: VMC, OSC, opentrack, Live Link, WebSocket, JSON lines)
# depends on motion.
# archive (the binary container the database is stored in) depends only on core.
add_subdirectory(core)
add_subdirectory(archive)
add_subdirectory(audio)
add_subdirectory(pitch)
add_subdirectory(prosody)
add_subdirectory(motion)
add_subdirectory(corpus)
add_subdirectory(database)
add_subdirectory(synthesis)
add_subdirectory(render)
add_subdirectory(evaluation)
add_subdirectory(live)

# The umbrella target: link headmotion::headmotion to get every stage.
add_library(headmotion INTERFACE)
add_library(headmotion::headmotion ALIAS headmotion)
target_link_libraries(headmotion INTERFACE ${HEADMOTION_ALL_MODULES})
