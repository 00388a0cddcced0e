# Bad unit file: a unit without projectors.
# expect: 3 | key 'projectors' | a list of 1 to 8 projectors
name: bad
cameras: []
