// Named views as `artimate render` sets its camera (viz/render.cpp): the focal point at the
// centre of the bounds, the camera along `direction`, parallel projection except for the
// oblique view, and VTK's ResetCamera fit (bounding sphere radius r: parallel scale r, or
// distance r / sin(15°) for the 30° perspective view angle). Model frame: x forward, y left,
// z up; `artimate render`'s sagittal/coronal/transverse are midsagittal/front/top here.
export const VIEWS = {
  midsagittal: { direction: [0, 1, 0], up: [0, 0, 1], parallel: true, render: 'sagittal' },
  front: { direction: [1, 0, 0], up: [0, 0, 1], parallel: true, render: 'coronal' },
  top: { direction: [0, 0, 1], up: [1, 0, 0], parallel: true, render: 'transverse' },
  oblique: { direction: [1, 1.2, 0.8], up: [0, 0, 1], parallel: false, render: 'oblique' },
};

export const VIEW_ANGLE_DEG = 30;

export function placeCamera(THREE, cameras, controls, box, name, aspect) {
  const v = VIEWS[name];
  const centre = box.getCenter(new THREE.Vector3());
  const r = box.getSize(new THREE.Vector3()).length() / 2 || 1;
  const dir = new THREE.Vector3(...v.direction).normalize();
  const cam = v.parallel ? cameras.ortho : cameras.persp;
  const dist = r / Math.sin((VIEW_ANGLE_DEG / 2) * Math.PI / 180);
  cam.position.copy(centre).addScaledVector(dir, dist);
  cam.up.set(...v.up);
  cam.near = dist / 100;
  cam.far = dist * 4;
  if (v.parallel) {
    cam.top = r; cam.bottom = -r; cam.left = -r * aspect; cam.right = r * aspect;
    cam.zoom = 1;
  } else {
    cam.fov = VIEW_ANGLE_DEG; cam.aspect = aspect;
  }
  cam.lookAt(centre);
  cam.updateProjectionMatrix();
  controls.object = cam;
  controls.target.copy(centre);
  controls.update();
  return cam;
}
