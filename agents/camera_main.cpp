// glint-camera --id I --source S: the aircraft's camera driver (agents/camera_driver.hpp). Publishes
// CAMERA_<I> (image_t, what glint-agent --camera reads) or, with --detect, BLOBS_<I> from the
// detector run in process; heartbeat STATUS_CAMERA_<I> with the counts and the accepted exposure/gain.
// --source FILE --frames CSV: each frame's index, time, height and roll/pitch from the frames CSV
// (glint-sim-agent --camera-capture's sidecar), so --detect needs no odometry.
#include "agents/camera_driver.hpp"

int main(int argc, char** argv) { return glint::agents::cameraMain(argc, argv); }
