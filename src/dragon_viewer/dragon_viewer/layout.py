"""
The Foxglove layout shipped in ``share/dragon_viewer/layouts/dragon.json`` (no rclpy).

Built with ``foxglove.layouts`` (the SDK's typed layout model), so the file is what the SDK says
a layout is: a top-down 3D panel with the benches (kinematics/markers) and the red layer over the
touching pair (viewer/contact_markers), a plot of the head's and tail's speeds, a plot of the
least clearance, and the latest turnaround plan. ``layouts/dragon.json`` in the source tree is
this module's output; a test checks that they agree. Regenerate it with
``python -m dragon_viewer.layout > src/dragon_viewer/layouts/dragon.json``.

>>> import json
>>> json.loads(layout_json('/dragon'))['version']
1
"""

import foxglove.layouts as fl

__all__ = ['build_layout', 'layout_json']

FRAME = 'dragon'


def build_layout(namespace='/dragon'):
    """Return the foxglove.layouts.Layout for the graph under ``namespace``."""
    ns = namespace.rstrip('/')
    scene = fl.ThreeDeePanel(title='Bench Dragon (top view)', config=fl.ThreeDeeConfig(
        follow_tf=FRAME, fixed_frame=FRAME, follow_mode='follow-none',
        camera_state=fl.ThreeDeeCameraState(perspective=False, distance=45.0, phi=0.0,
                                            theta_offset=0.0, target=(0.0, 0.0, 0.0)),
        topics={
            ns + '/kinematics/markers': fl.BaseRendererRosMarkerTopicSettings(visible=True),
            ns + '/viewer/contact_markers': fl.BaseRendererRosMarkerTopicSettings(visible=True),
            ns + '/handle_poses': fl.BaseRendererPosesTopicSettings(visible=False),
        }))
    speeds = fl.PlotPanel(title='Speeds (m/s)', config=fl.PlotConfig(paths=[
        fl.PlotSeries(value=ns + '/dragon_state.speeds[0]', label='head (handle 0)',
                      timestamp_method='receiveTime'),
        fl.PlotSeries(value=ns + '/dragon_state.speeds[223]', label='tail (handle 223)',
                      timestamp_method='receiveTime'),
    ], show_legend=True))
    clearance = fl.PlotPanel(title='Least clearance (m); below 0 = benches overlap',
                             config=fl.PlotConfig(paths=[
                                 fl.PlotSeries(value=ns + '/contacts.min_clearance',
                                               label='least clearance',
                                               timestamp_method='receiveTime')],
                                 show_legend=True))
    plan = fl.RawMessagesPanel(title='Turnaround plan', config=fl.RawMessagesConfig(
        topic_path=ns + '/planner/plan'))
    plots = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=speeds), fl.SplitItem(content=clearance),
        fl.SplitItem(content=plan)])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=2, content=scene), fl.SplitItem(proportion=1, content=plots)]))


def layout_json(namespace='/dragon'):
    """Return the layout as the JSON text of the shipped file (sorted keys, indented)."""
    import json
    return json.dumps(json.loads(build_layout(namespace).to_json()), indent=2,
                      sort_keys=True) + '\n'


if __name__ == '__main__':
    print(layout_json(), end='')
