// Two-sided Lambert plus ambient, light from the camera's side (u_light, world frame).
in vec3 v_normal;
in vec4 v_color;
uniform vec3 u_light;
out vec4 frag_color;
void main() {
  vec3 n = normalize(v_normal);
  float diffuse = abs(dot(n, normalize(u_light)));
  frag_color = vec4(v_color.rgb * (0.35 + 0.65 * diffuse), v_color.a);
}
