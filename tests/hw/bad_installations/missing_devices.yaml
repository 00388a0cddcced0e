# Bad installation: no projectors or cameras.
name: bad
room: {size_mm: [3000, 3000, 3000]}
# expect: 2 | key 'projectors' | a list of 1 to 16 projectors
# expect: 2 | key 'cameras' | a list of 1 to 16 cameras
