a_from_b: {quaternion: [0, 0, 0, 2], translation: [0, 0, 0]}
