a_from_b: {quaternion: [0, 0, 0, 1], translation: [0, 2e6, 0]}
