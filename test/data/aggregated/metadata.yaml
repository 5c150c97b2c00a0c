rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 320000000
  files:
  - duration:
      nanoseconds: 320000000
    message_count: 18
    path: aggregated.mcap
    starting_time:
      nanoseconds_since_epoch: 99981000000
  message_count: 18
  relative_file_paths:
  - aggregated.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 99981000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 2
    topic_metadata:
      name: /road_contacts
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/MultiDOFJointState
      type_description_hash: 
        RIHS01_4d4ded702cfba7ff3ec783835c1a1425f75e53939a430ff355d1fee4b3bbc40b
  - message_count: 16
    topic_metadata:
      name: /wheel_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/MultiDOFJointState
      type_description_hash: 
        RIHS01_4d4ded702cfba7ff3ec783835c1a1425f75e53939a430ff355d1fee4b3bbc40b
  version: 9
