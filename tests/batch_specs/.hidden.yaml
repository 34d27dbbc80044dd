not: [a spec
