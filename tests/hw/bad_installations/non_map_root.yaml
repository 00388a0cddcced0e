# Bad installation: a list at the top.
- name: bad
# expect: 2 | document | a map of settings
