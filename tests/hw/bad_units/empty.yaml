# Bad unit file: nothing but comments: an empty document.
# expect: 1 | document | a map of unit settings with at least 'name' and 'projectors'
