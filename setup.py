"""ament_python build of impulse_ros (also installable with pip into a venv)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'impulse_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=['impulse_ros', 'impulse_ros.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/msg_schemas', glob('msg_schemas/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='impulse_ros maintainers',
    maintainer_email='maintainers@impulse-ros.dev',
    description='Impulsive manipulation planner and simulated puck for ROS 2 Jazzy.',
    license='Apache-2.0',
    extras_require={'plot': ['matplotlib'],
                    'atlas': ['dask[distributed]>=2024.1', 'pyarrow>=15', 'matplotlib']},
    entry_points={
        'console_scripts': [
            'planner_node = impulse_ros.nodes.entry:planner_main',
            'sim_puck_node = impulse_ros.nodes.entry:sim_puck_main',
            'impulse-demo = impulse_ros.demo:main',
            'impulse-plan = impulse_ros.plan:main',
            'impulse-plot = impulse_ros.plot:main',
            'impulse-atlas = impulse_ros.atlas.cli:main',
        ],
    },
)
