# Bad unit file: a bare word at the root.
# expect: 3 | document | a map of settings
lc4500
