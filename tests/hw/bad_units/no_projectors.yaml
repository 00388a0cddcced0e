# Bad unit file: an empty projector list.
# expect: 4 | key 'projectors' | a list of 1 to 8 projectors (0 given)
name: bad
projectors: []
