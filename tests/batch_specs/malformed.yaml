env_vars: {x: bool}
sys_vars: {y: bool}
sys_prog: ["y & zz"]
