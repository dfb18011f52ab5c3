a_from_b: &x {quaternion: [0, 0, 0, 1], translation: [1, 2, 3]}
b_from_c: *x
? [complex, key]
: 1
