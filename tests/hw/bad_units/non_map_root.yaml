# Bad unit file: a list at the root.
# expect: 3 | document | a map of settings
- name: bad
- projectors: []
