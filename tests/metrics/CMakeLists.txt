foreach(suite pose axes trajectory_io association alignment segment_errors trajectory_errors protocol kitti_reference
              statistics rpe per_frame_scale peer_reference trajectory_pairing trajectory_edit drift_attribution
              error_growth frame_spans)
  vo_bench_add_test(${suite}_test SRCS ${suite}_test.cc LINK_LIBS vo_metrics)
endforeach()
